/* fuzz_replay.h: the main() of every fuzz target built without libFuzzer (the gcc build):
 * each argument is an input file or a folder of them, each fed once to the target's
 * LLVMFuzzerTestOneInput. Prints "NAME: N inputs replayed, M unreadable"; exits 1 when an
 * input could not be read or none was given. Include it once, after the target's
 * LLVMFuzzerTestOneInput, under #ifndef CILIUM_LIBFUZZER, and call fuzz_replay_main. */
#ifndef CILIUM_FUZZ_REPLAY_H
#define CILIUM_FUZZ_REPLAY_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* One input (at most 1 MiB read); 0, or 1 when it cannot be opened. */
static inline int fuzz_replay_file(const char *name, const char *path)
{
    static uint8_t in[1 << 20];
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "%s: cannot open %s\n", name, path);
        return 1;
    }
    size_t n = fread(in, 1, sizeof in, f);
    fclose(f);
    LLVMFuzzerTestOneInput(in, n);
    return 0;
}

static inline int fuzz_replay_main(const char *name, int argc, char **argv)
{
    int files = 0, errors = 0;
    for (int i = 1; i < argc; i++) {
        DIR *dir = opendir(argv[i]);
        if (!dir) {
            errors += fuzz_replay_file(name, argv[i]);
            files++;
            continue;
        }
        struct dirent *e;
        while ((e = readdir(dir))) {
            char path[4096];
            if (e->d_name[0] == '.')
                continue;
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            errors += fuzz_replay_file(name, path);
            files++;
        }
        closedir(dir);
    }
    printf("%s: %d inputs replayed, %d unreadable\n", name, files, errors);
    return errors || files == 0;
}

#endif
