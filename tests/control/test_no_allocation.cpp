// The control loop must not allocate: count global operator new calls around the hot calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#include "clearbag/control/denoiser.hpp"
#include "clearbag/control/pd_controller.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// The whole family of global allocation functions is replaced, each through malloc / free, so
// that every allocation is counted and every pointer is freed by the function family that made it
// (the library's nothrow new, used e.g. by std::stable_sort's buffer, would otherwise meet this
// file's delete: an alloc-dealloc mismatch under AddressSanitizer).
namespace {
void* counted_alloc(std::size_t n, std::size_t align) noexcept {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
void* counted_alloc_or_throw(std::size_t n, std::size_t align) {
  if (void* p = counted_alloc(n, align)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc_or_throw(n, 0); }
void* operator new[](std::size_t n) { return counted_alloc_or_throw(n, 0); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

using namespace clearbag;
using namespace clearbag::control;

namespace {
void benchmark_keep(const void* p) { asm volatile("" : : "g"(p) : "memory"); }
}  // namespace

namespace {
struct Counting {
  Counting() {
    g_allocations = 0;
    g_counting = true;
  }
  ~Counting() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};
}  // namespace

TEST(NoAllocation, ControlStepAllocatesNothing) {
  const ArmModel model(sawyer_description());
  PdController pd(model);
  KinematicsWorkspace ws(model);
  Jacobian67 J;
  PoseTrajectory traj(
      tool_pose(model, model.q_neutral),
      [&] {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() << 0.5, 0.1, 0.0;
        X.linear() = R_WG_from_yaw(1.0);
        return X;
      }(),
      0.0, 2.0);
  JointVector q = model.q_neutral;
  long n = 0;
  {
    Counting c;
    for (int k = 0; k < 100; ++k) {
      const ControlOutput out = pd.update(q, 0.005 * k, traj.sample(0.005 * k));
      q += 0.005 * out.qdot_rad_s;
      forward_kinematics(model, q, ws);
      jacobian_WE(model, ws, J);
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
}

TEST(NoAllocation, DenoiserUpdateAllocatesNothing) {
  Denoiser d;
  GraspPose g;
  long n = 0;
  {
    Counting c;
    for (int k = 0; k < 500; ++k) {
      g.p_WG << 0.5 + 0.0001 * (k % 50), 0.1, -0.015;
      g.theta_rad = 0.01 * k;
      d.add(g, 0.05 * k);
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
  EXPECT_NEAR(d.size(), 200, 1);  // the last 10 s at 20 Hz
}

TEST(NoAllocation, CounterSeesAnAllocation) {
  // the counter itself works (so the tests above can fail)
  long n = 0;
  {
    Counting c;
    std::vector<double> v(10, 1.0);  // through std::allocator, not elidable
    benchmark_keep(v.data());
    n = c.count();
  }
  EXPECT_EQ(n, 1);
}
