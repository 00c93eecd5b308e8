/* sim_reference.c: the symmetric reference run of K and Fbar / Fbar_sym (see sim.h). */
#include "sim.h"

#include <stdio.h>
#include <string.h>

int sim_reference_model(const sim_model *m, sim_model *ref)
{
    /* tanh laws: E_L = E_R at the same E_R; a limited joint with E > 0 (the exact locking
     * limit): the same E without the stops. Anything else has no symmetric counterpart. */
    int tanh = m->fil.law.kind != FIL_LAW_UNIFORM;
    int limited = m->fil.limits != FIL_LIMITS_NONE && m->fil.law.E > 0.0;
    if (!tanh && !limited)
        return -1;
    *ref = *m; /* shares the geometry and drag arrays: sim_data_new copies them */
    ref->fil.law.kind = FIL_LAW_UNIFORM;
    ref->fil.law.E = tanh ? m->fil.law.E_R : m->fil.law.E;
    ref->fil.limits = FIL_LIMITS_NONE;
    fil_model_prepare(&ref->fil);
    return 0;
}

int sim_reference_run(const sim_model *m, const sim_analysis *main_run, sim_reference *out)
{
    memset(out, 0, sizeof *out);
    sim_model ref;
    if (sim_reference_model(m, &ref)) {
        snprintf(out->error, sizeof out->error,
                 "K: needs a tanh law (E_L, E_R) or limits with E > 0; not computed");
        return out->status = SIM_REF_NONE;
    }
    sim_analysis an;
    sim_data *d = sim_data_new(&ref);
    if (!d || sim_analysis_init(&an, &ref)) {
        sim_data_free(d);
        snprintf(out->error, sizeof out->error, "symmetric reference run: out of memory");
        return out->status = SIM_REF_FAILED;
    }
    sim_observer o = { sim_analysis_sample, sim_analysis_end_period, &an };
    sim_status st = sim_run(d, &o, &out->info);
    if (st != SIM_OK) {
        snprintf(out->error, sizeof out->error, "symmetric reference run failed: %s",
                 sim_data_error(d));
        out->status = SIM_REF_FAILED;
    } else {
        out->pin_force_mean_sym = an.pin_force_mean;
        out->pin_force_ratio = main_run->pin_force_mean / an.pin_force_mean;
        if (sim_analysis_K(m, main_run->kmax, an.kmax, &out->K, &out->K_max, &out->s_max)) {
            snprintf(out->error, sizeof out->error,
                     "K: no joint, or a joint that never bends in the symmetric run");
            out->status = SIM_REF_NO_K;
        } else {
            out->status = SIM_REF_OK;
        }
    }
    sim_data_free(d);
    sim_analysis_free(&an);
    return out->status;
}
