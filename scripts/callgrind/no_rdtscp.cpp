// Lets valgrind 3.19 run our binaries on a CPU that valgrind believes has no
// RDTSCP: libhwy calibrates its timer at load time with RDTSCP, valgrind then
// stops with SIGILL before main. Preloaded, this replaces that calibration
// with a constant; nothing we measure reads Highway's timer.
namespace hwy::platform {
double TimerResolution() { return 1e-9; }
}  // namespace hwy::platform
