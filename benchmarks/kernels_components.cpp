// The PID regressor, deadzone and normalisation wrappers (kernels.hpp).
#include "kernels.hpp"

RCAC_BENCH_PID_LIST(RCAC_BENCH_PID_KERNEL)
RCAC_BENCH_MAP_LIST(RCAC_BENCH_MAP_KERNEL)
RCAC_BENCH_FILTER_LIST(RCAC_BENCH_FILTER_KERNEL)
