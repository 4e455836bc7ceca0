// The double-precision updater wrappers (kernels.hpp); not built for the Cortex-M4F.
#include "kernels.hpp"

RCAC_BENCH_RCAC_DOUBLE_LIST(RCAC_BENCH_RCAC_KERNEL)
RCAC_BENCH_MIMO_DOUBLE_LIST(RCAC_BENCH_MIMO_KERNEL)
