// Runtime dispatch for the landing map's per-pixel passes: AVX-512 (x86-64-v4) or AVX2 where the
// processor has them (AVX2 takes a third off the whole map, AVX-512 about 5 % more), the baseline
// build elsewhere.
#pragma once

#define PERCH_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
