// Google Benchmark program of the trials module: the workloads of `clearbag bench`'s trials rows
// (BM_trials_sensor_noise, BM_trials_dry_run).
#include "register_workloads.hpp"

namespace {
const bool registered = clearbag::bench::register_workloads(clearbag::bench::trials_workloads());
}  // namespace
