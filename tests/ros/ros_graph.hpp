#pragma once
// Test harness for the ROS tests: a real roscore on 127.0.0.1 at a free port, started and stopped
// by the test process itself, child node processes started and stopped by their PIDs, and the
// test process joined to the graph as a ROS node of its own.
//
// One graph per test process (ctest runs each test in its own process). Logs go to a temporary
// ROS_HOME that is removed at exit (kept when CLEARBAG_KEEP_ROS_LOGS is set).

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace clearbag::rostest {

/// True when roscore is installed (the tests skip otherwise).
bool ros_tools_available();

/// A child process, stopped (SIGINT, then SIGKILL after a timeout) by its PID.
class Child {
 public:
  /// Starts argv[0] (a path) with the current environment; stdout and stderr go to log_path.
  Child(std::vector<std::string> argv, std::string log_path);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  int pid() const { return pid_; }
  /// True while the process has not exited.
  bool running();
  /// Sends SIGINT and waits up to timeout_s for the exit, then SIGKILL. Returns the exit status
  /// (-signal when killed by a signal). Idempotent.
  int stop(double timeout_s = 5.0);
  /// Waits up to timeout_s for the process to exit on its own; returns its status or nullopt.
  std::optional<int> wait_exit(double timeout_s);
  /// The last max_chars characters of its log.
  std::string log_tail(std::size_t max_chars = 3000) const;

 private:
  int pid_ = -1;
  std::string log_path_;
  std::optional<int> status_;
};

/// The test process's graph: roscore, environment, this process as a node, spawned nodes.
class RosGraph {
 public:
  /// Starts roscore and joins it (once per process). Fails the test (returns nullptr) when the
  /// master does not come up within 20 s.
  static RosGraph* get();
  /// Stops everything (called at exit by a gtest environment).
  static void tear_down();

  /// Starts a clearbag node binary (clearbag_vision_node, ...) from the build folder, or a program
  /// given by absolute path (/usr/bin/rosbag), with the given arguments (ROS remaps and
  /// _private:=params). The graph keeps it; stop it by PID with the returned Child. The private
  /// parameters of a clearbag node (/<binary>/...) are deleted first: pass a node's parameters as
  /// arguments.
  Child& start_node(const std::string& binary, const std::vector<std::string>& args = {});
  ::ros::NodeHandle& nh() { return *nh_; }
  const std::string& master_uri() const { return master_uri_; }
  const std::string& log_dir() const { return log_dir_; }

 private:
  RosGraph() = default;
  std::unique_ptr<Child> roscore_;
  std::vector<std::unique_ptr<Child>> nodes_;
  std::unique_ptr<::ros::NodeHandle> nh_;
  std::unique_ptr<::ros::AsyncSpinner> spinner_;
  std::string master_uri_, log_dir_;
  int n_started_ = 0;
};

/// Polls pred every 5 ms until it holds or timeout_s passes; returns whether it held.
bool wait_until(const std::function<bool()>& pred, double timeout_s);

/// Seconds on the steady clock.
double now_s();

/// Calls f at rate_hz on its own thread until stop() or destruction.
class Ticker {
 public:
  Ticker(double rate_hz, std::function<void()> f);
  ~Ticker() { stop(); }
  void stop();

 private:
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

/// Percentile q in [0, 1] of the values (nearest rank); NaN when empty.
double percentile(std::vector<double> v, double q);

}  // namespace clearbag::rostest

/// Skips the test when ROS tools are missing; fails it when the master cannot start.
#define CLEARBAG_REQUIRE_ROS_GRAPH(graph_var)                                             \
  if (!clearbag::rostest::ros_tools_available()) GTEST_SKIP() << "roscore not installed"; \
  clearbag::rostest::RosGraph* graph_var = clearbag::rostest::RosGraph::get();            \
  ASSERT_NE(graph_var, nullptr) << "roscore did not start"
