/* sim_kernels.h: compiled-in vector and linear-algebra kernels for the CVODE runs of the
 * simulators (sim.c's N-link filament, beam_run.c's beam).
 *
 * Why: the Debian SUNDIALS 6.4 libraries are built without optimisation, so their serial
 * N_Vector operations and dense/band LU run at a few times the cost of the same loops compiled
 * here; at the filament's sizes (19 unknowns at N = 20, a few hundred for the beam) these
 * dominate a step (`cilium bench` measures both side by side, docs/speed.md). Nothing here
 * changes a result beyond rounding: the same operations, the same LU with partial pivoting
 * (LAPACK over OpenBLAS instead of SUNDIALS' own).
 *
 * - sim_kernels_nvector(v): replaces the element-wise operations CVODE uses in v's ops table
 *   (clones inherit it) and enables the fused ones. v must be a serial N_Vector.
 * - sim_kernels_dense_solver(ctx): a matrix-based SUNLinearSolver for a SUNDenseMatrix: setup
 *   factors with LAPACK dgetrf and forms the inverse (dgetri), a solve is one dgemv (the
 *   Newton matrix is factored rarely and solved with many times, so the inverse pays).
 * - sim_kernels_band_solver(ctx): the same for a SUNBandMatrix (whose storage is LAPACK's band
 *   layout): dgbtrf at setup, dgbtrs per solve.
 * - sim_kernels_matrix(A): replaces the dense or band matrix's copy / scale-add-identity / zero
 *   operations (CVODE's lsetup forms I - gamma J with them).
 * Each solver owns its pivots and workspace (freed with SUNLinSolFree); sized at the first
 * setup, re-sized if the matrix grows. Functions return NULL / nonzero on allocation failure. */
#ifndef CILIUM_SIM_KERNELS_H
#define CILIUM_SIM_KERNELS_H

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

void sim_kernels_nvector(N_Vector v);
SUNLinearSolver sim_kernels_dense_solver(SUNContext ctx);
SUNLinearSolver sim_kernels_band_solver(SUNContext ctx);
void sim_kernels_matrix(SUNMatrix A);

#endif
