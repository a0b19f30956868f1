#pragma once
// Host/device qualifier for the kernels: empty on the CPU; a CUDA/HIP build
// defines it as __host__ __device__ so the same expressions run on the GPU.
#ifndef PFW_HD
#if defined(__CUDACC__) || defined(__HIPCC__)
#define PFW_HD __host__ __device__
#else
#define PFW_HD
#endif
#endif

// Forces inlining of the per-contact law into the force loops (GCC and
// clang otherwise keep one out-of-line copy for its two call sites).
#ifndef PFW_INLINE
#if defined(__GNUC__)
#define PFW_INLINE inline __attribute__((always_inline))
#else
#define PFW_INLINE inline
#endif
#endif
