/*
 * libFuzzer target for the pairs reader of `geobound pairs` (src/cli/pairs_read.c):
 * the first byte sets the mesh's vertex count (0..255), the rest is the file, read in
 * blocks of 3 pairs as the command reads its blocks. Checks that every pair it returns
 * is in range and that a failure leaves a message naming the file. Under CTest the
 * same target replays tests/fuzz/corpus/pairs/ (replay.c).
 */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    size_t n_verts = data[0];
    /* fmemopen of 0 bytes fails on some libcs: give it one byte it may read past */
    FILE *f = fmemopen(size > 1 ? (void *)(data + 1) : (void *)"\n", size > 1 ? size - 1 : 1, "r");
    if (!f)
        return 0;
    cli_pairs_reader r;
    cli_pairs_reader_init(&r, f, "fuzz.tsv", n_verts);
    geob_id pairs[6];
    size_t n, total = 0;
    while (cli_pairs_read(&r, pairs, 3, &n) && n) {
        for (size_t k = 0; k < 2 * n; k++)
            if (pairs[k] >= n_verts)
                abort(); /* out of range: the reader's check failed */
        total += n;
    }
    if (r.failed && strncmp(r.msg, "fuzz.tsv: line ", 15) != 0)
        abort(); /* every failure names the file and the line */
    if (!r.failed && total != r.n_pairs)
        abort();
    fclose(f);
    return 0;
}
