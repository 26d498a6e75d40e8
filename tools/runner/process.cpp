#include "process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace ilogmr::runner {

std::atomic<bool> g_interrupted{false};

namespace {
void on_signal(int) { g_interrupted.store(true); }

int decode_status(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}
// The child's side of the fork (async-signal-safe calls only): its own process group (a
// terminal's Ctrl-C reaches only the experiment, which stops its children in order), death with
// the parent, stdin from /dev/null, stdout and stderr to the log, then exec. If exec fails, its
// errno goes to the parent through err_fd.
[[noreturn]] void exec_child(char* const* argv, int log_fd, int err_fd, pid_t parent) {
  setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);
  const int devnull = open("/dev/null", O_RDONLY);
  if (devnull >= 0) dup2(devnull, 0);
  dup2(log_fd, 1);
  dup2(log_fd, 2);
  for (int fd = 3; fd < 1024; ++fd)
    if (fd != err_fd) close(fd);
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGPIPE, &sa, nullptr);
  execv(argv[0], argv);
  const int e = errno;
  ssize_t w = write(err_fd, &e, sizeof e);
  (void)w;
  _exit(127);
}
}  // namespace

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

void throw_if_interrupted() {
  if (g_interrupted.load()) throw std::runtime_error("interrupted");
}

Process::Process(std::string name, std::vector<std::string> argv, const std::string& log_path)
    : name_(std::move(name)), argv_(std::move(argv)), log_path_(log_path) {
  if (argv_.empty()) throw std::runtime_error(name_ + ": empty command line");
  if (access(argv_[0].c_str(), X_OK) != 0)
    throw std::runtime_error(name_ + ": cannot execute " + argv_[0] + " (" + std::strerror(errno) + "); is it built?");
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<char*> cargv;
  for (std::string& a : argv_) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const int log_fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error(name_ + ": cannot open log " + log_path + ": " + std::strerror(errno));
  int err_pipe[2];
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(log_fd);
    throw std::runtime_error(name_ + ": pipe: " + std::strerror(errno));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(log_fd);
    close(err_pipe[0]);
    close(err_pipe[1]);
    throw std::runtime_error(name_ + ": fork: " + std::strerror(e));
  }
  if (pid == 0) exec_child(cargv.data(), log_fd, err_pipe[1], parent);
  close(log_fd);
  close(err_pipe[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = read(err_pipe[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  close(err_pipe[0]);
  pid_ = pid;
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    reap(true);
    pid_ = -1;
    throw std::runtime_error(name_ + ": exec " + argv_[0] + " failed: " + std::strerror(child_errno));
  }
}

Process::~Process() {
  if (pid_ > 0 && !status_) stop();
}

std::string Process::command_line() const {
  std::string s;
  for (const std::string& a : argv_) {
    if (!s.empty()) s += ' ';
    s += a;
  }
  return s;
}

bool Process::reap(bool block) {
  if (status_) return true;
  if (pid_ <= 0) return true;
  int st = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &st, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == pid_) {
    status_ = decode_status(st);
    return true;
  }
  if (r < 0) {  // not our child any more (should not happen): treat as gone
    status_ = -1;
    return true;
  }
  return false;
}

bool Process::running() { return !reap(false); }

std::optional<int> Process::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto pause = std::chrono::milliseconds(1);
  while (!reap(false)) {
    if (std::chrono::steady_clock::now() >= deadline || g_interrupted.load()) return std::nullopt;
    std::this_thread::sleep_for(pause);
    if (pause < std::chrono::milliseconds(20)) pause *= 2;
  }
  return status_;
}

int Process::stop(std::chrono::milliseconds grace) {
  if (reap(false)) return *status_;
  kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (!reap(false)) {
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid_, SIGKILL);
      reap(true);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return *status_;
}

std::string Process::log_tail(std::size_t bytes) const {
  std::ifstream in(log_path_, std::ios::binary);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > static_cast<std::streamoff>(bytes) ? size - static_cast<std::streamoff>(bytes) : 0;
  in.seekg(from);
  std::string s(static_cast<std::size_t>(size - from), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

}  // namespace ilogmr::runner
