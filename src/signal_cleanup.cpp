#include "signal_cleanup.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <mutex>

namespace grainscale::detail {
namespace {

constexpr int kPathSlots = 16;
constexpr int kGroupSlots = 4;
constexpr std::size_t kMaxPath = 4096;
constexpr int kFatalSignals[] = {SIGINT, SIGTERM, SIGHUP};

// Fixed storage: the handler may only read memory that is never reallocated.
char g_paths[kPathSlots][kMaxPath];
std::atomic<bool> g_path_used[kPathSlots];
std::atomic<pid_t> g_group_pid[kGroupSlots];
std::atomic<pid_t> g_group_pgid[kGroupSlots];

static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

void sleep_ms(long ms) {
  timespec t{ms / 1000, (ms % 1000) * 1000000L};
  while (::nanosleep(&t, &t) != 0 && errno == EINTR) {}
}

extern "C" void on_fatal_signal(int signal) {
  const int saved_errno = errno;
  for (int i = 0; i < kGroupSlots; ++i) {
    const pid_t pgid = g_group_pgid[i].load();
    if (pgid > 0) ::kill(-pgid, signal);
  }
  for (int i = 0; i < kGroupSlots; ++i) {
    const pid_t pid = g_group_pid[i].load(), pgid = g_group_pgid[i].load();
    if (pgid > 0) stop_process_group(pid, pgid, signal, 5000);
  }
  for (int i = 0; i < kPathSlots; ++i) {
    if (g_path_used[i].load()) ::unlink(g_paths[i]);
  }
  // End as the signal would have: the default action, delivered when the handler returns.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(signal, &dfl, nullptr);
  ::raise(signal);
  errno = saved_errno;
}

void install_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int s : kFatalSignals) {
      struct sigaction old {};
      if (::sigaction(s, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction act {};
      act.sa_handler = on_fatal_signal;
      sigemptyset(&act.sa_mask);
      for (const int t : kFatalSignals) sigaddset(&act.sa_mask, t);  // one cleanup at a time
      act.sa_flags = SA_RESTART;
      ::sigaction(s, &act, nullptr);
    }
  });
}

}  // namespace

void stop_process_group(pid_t pid, pid_t pgid, int signal, int grace_ms) {
  ::kill(-pgid, signal);
  bool reaped = pid <= 0;
  for (int waited = 0; waited < grace_ms; waited += 20) {
    if (!reaped) {
      int status = 0;
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      reaped = r == pid || (r < 0 && errno == ECHILD);
    }
    if (reaped && ::kill(-pgid, 0) != 0) return;  // the whole group is gone
    sleep_ms(20);
  }
  ::kill(-pgid, SIGKILL);
  if (!reaped) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  }
  for (int waited = 0; waited < 2000 && ::kill(-pgid, 0) == 0; waited += 20) sleep_ms(20);
}

RemoveOnSignal::RemoveOnSignal(const std::string& path) {
  if (path.size() >= kMaxPath) return;
  install_handlers_once();
  // The slot is marked used only once the path is in place: the handler never reads half a path.
  static std::mutex claim;
  std::lock_guard<std::mutex> lock(claim);
  for (int i = 0; i < kPathSlots; ++i) {
    if (g_path_used[i].load()) continue;
    std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
    g_path_used[i].store(true);
    slot_ = i;
    return;
  }
}

RemoveOnSignal::~RemoveOnSignal() {
  if (slot_ >= 0) g_path_used[slot_].store(false);
}

ForwardSignalsToGroup::ForwardSignalsToGroup(pid_t pid, pid_t pgid) {
  install_handlers_once();
  for (int i = 0; i < kGroupSlots; ++i) {
    pid_t expected = 0;
    if (g_group_pgid[i].compare_exchange_strong(expected, -1)) {  // claimed, not yet visible
      g_group_pid[i].store(pid);
      g_group_pgid[i].store(pgid);
      slot_ = i;
      return;
    }
  }
}

ForwardSignalsToGroup::~ForwardSignalsToGroup() {
  if (slot_ < 0) return;
  g_group_pid[slot_].store(0);
  g_group_pgid[slot_].store(0);
}

BlockFatalSignals::BlockFatalSignals() {
  sigset_t block;
  sigemptyset(&block);
  for (const int s : kFatalSignals) sigaddset(&block, s);
  ::pthread_sigmask(SIG_BLOCK, &block, &previous_);
}

BlockFatalSignals::~BlockFatalSignals() { ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

}  // namespace grainscale::detail
