#include "ros_graph.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace clearbag::rostest {
namespace fs = std::filesystem;

bool ros_tools_available() { return ::access("/usr/bin/roscore", X_OK) == 0; }

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const double end = now_s() + timeout_s;
  while (now_s() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - (q > 0 ? 1 : 0));
  return v[i];
}

namespace {
int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

std::string node_dir() {
  // CLEARBAG_CLI is <build>/clearbag; the node binaries sit next to it.
  return fs::path(CLEARBAG_CLI).parent_path().string();
}

RosGraph*& instance() {
  static RosGraph* g = nullptr;
  return g;
}

struct TearDownEnvironment : ::testing::Environment {
  void TearDown() override { RosGraph::tear_down(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new TearDownEnvironment);
}  // namespace

Child::Child(std::vector<std::string> argv, std::string log_path) : log_path_(std::move(log_path)) {
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(cargv[0], cargv.data());
    std::_Exit(127);
  }
}

Child::~Child() { stop(); }

bool Child::running() {
  if (status_ || pid_ <= 0) return false;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
    return false;
  }
  return true;
}

std::optional<int> Child::wait_exit(double timeout_s) {
  wait_until([&] { return !running(); }, timeout_s);
  return status_;
}

int Child::stop(double timeout_s) {
  if (pid_ <= 0) return -1;
  if (running()) {
    ::kill(pid_, SIGINT);
    if (!wait_exit(timeout_s)) {
      ::kill(pid_, SIGKILL);
      wait_exit(5.0);
    }
  }
  return status_.value_or(-1);
}

std::string Child::log_tail(std::size_t max_chars) const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > max_chars ? s.substr(s.size() - max_chars) : s;
}

RosGraph* RosGraph::get() {
  if (instance()) return instance();
  auto* g = new RosGraph();
  const int port = free_port();
  char dir_template[] = "/tmp/clearbag_ros_test_XXXXXX";
  g->log_dir_ = ::mkdtemp(dir_template);
  g->master_uri_ = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", g->master_uri_.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  ::setenv("ROS_HOME", g->log_dir_.c_str(), 1);
  ::setenv("ROSCONSOLE_STDOUT_LINE_BUFFERED", "1", 1);
  g->roscore_ = std::make_unique<Child>(
      std::vector<std::string>{"/usr/bin/roscore", "-p", std::to_string(port)},
      g->log_dir_ + "/roscore.log");
  int argc = 0;
  ::ros::init(argc, nullptr, "clearbag_test",
              ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName |
                  ::ros::init_options::NoRosout);
  const bool up = wait_until([] { return ::ros::master::check(); }, 20.0);
  if (!up) {
    ADD_FAILURE() << "roscore on " << g->master_uri_ << " did not answer; its log:\n"
                  << g->roscore_->log_tail();
    g->roscore_->stop();
    delete g;
    return nullptr;
  }
  g->nh_ = std::make_unique<::ros::NodeHandle>();
  g->spinner_ = std::make_unique<::ros::AsyncSpinner>(2);
  g->spinner_->start();
  instance() = g;
  return g;
}

void RosGraph::tear_down() {
  RosGraph* g = instance();
  if (!g) return;
  for (auto& n : g->nodes_) n->stop();
  g->spinner_->stop();
  g->nh_.reset();
  ::ros::shutdown();
  g->roscore_->stop(10.0);
  if (!std::getenv("CLEARBAG_KEEP_ROS_LOGS")) {
    std::error_code ec;
    fs::remove_all(g->log_dir_, ec);
  }
  delete g;
  instance() = nullptr;
}

Child& RosGraph::start_node(const std::string& binary, const std::vector<std::string>& args) {
  // A clearbag node's private parameters (_name:=value) outlive it on the master: clear those of
  // an earlier node of the same name, so that tests run in one process do not inherit them.
  if (binary.front() != '/') ::ros::param::del("/" + binary);
  std::vector<std::string> argv{binary.front() == '/' ? binary : node_dir() + "/" + binary};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string log = log_dir_ + "/" + fs::path(binary).filename().string() + "_" +
                          std::to_string(n_started_++) + ".log";
  nodes_.push_back(std::make_unique<Child>(argv, log));
  return *nodes_.back();
}

Ticker::Ticker(double rate_hz, std::function<void()> f) {
  thread_ = std::thread([this, rate_hz, f = std::move(f)] {
    using clock = std::chrono::steady_clock;
    const auto period =
        std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    auto next = clock::now();
    while (!quit_) {
      f();
      next += period;
      std::this_thread::sleep_until(next);
    }
  });
}

void Ticker::stop() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace clearbag::rostest
