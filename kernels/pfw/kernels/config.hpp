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
