// cad/csg_workers.cc: region evaluations in forked worker processes (csg_workers.h).
//
// Each worker is forked with the parent's memory (the database and region programs,
// copy-on-write) and one socket pair. The parent sends a region index (8 bytes); the
// worker evaluates it with no threads of its own and sends back a frame:
//   u64 index, u8 status (0 mesh, 1 InputError), then
//   status 0: i64 tessellated, booleans, skipped, failed, closed; u64 nv, nt; nv*3
//             doubles; nt*3 i32;
//   status 1: three strings (u64 length + bytes): file, key, problem.
// Anything else (the worker exits, is killed by a signal, sends a short frame, or takes
// longer than the limit) is a failure of that region, evaluated again by `fallback`.
#include "cad/csg_workers.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <optional>
#include <stdexcept>

#include "geometry/error.h"

namespace mv::brlcad::detail {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------
// Byte transport over a stream socket (MSG_NOSIGNAL: a dead peer is an error, not a
// SIGPIPE that would end this process).

bool send_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t k = ::send(fd, p, size, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    size -= static_cast<std::size_t>(k);
  }
  return true;
}

bool recv_all(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t k = ::recv(fd, p, size, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    size -= static_cast<std::size_t>(k);
  }
  return true;
}

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
void put_string(std::string& out, const std::string& s) {
  put<std::uint64_t>(out, s.size());
  out += s;
}

std::string encode(std::uint64_t index, const RegionMesh& r) {
  std::string out;
  put(out, index);
  put<std::uint8_t>(out, 0);
  for (const std::int64_t v : {std::int64_t(r.triangles_tessellated), std::int64_t(r.booleans),
                               std::int64_t(r.booleans_skipped), std::int64_t(r.booleans_failed), std::int64_t(r.closed)})
    put(out, v);
  put<std::uint64_t>(out, r.mesh.positions.size());
  put<std::uint64_t>(out, r.mesh.triangles.size());
  for (const Eigen::Vector3d& p : r.mesh.positions) out.append(reinterpret_cast<const char*>(p.data()), 3 * sizeof(double));
  for (const auto& t : r.mesh.triangles) out.append(reinterpret_cast<const char*>(t.data()), 3 * sizeof(int));
  return out;
}

std::string encode(std::uint64_t index, const InputError& e) {
  std::string out;
  put(out, index);
  put<std::uint8_t>(out, 1);
  put_string(out, e.file());
  put_string(out, e.key());
  put_string(out, e.problem());
  return out;
}

// Frames past this are refused as corrupt: far above the 10 M triangle limit's 420 MB.
constexpr std::uint64_t kMaxItems = std::uint64_t(1) << 28;

bool read_string(int fd, std::string& s) {
  std::uint64_t n = 0;
  if (!recv_all(fd, &n, sizeof n) || n > (1u << 20)) return false;
  s.resize(n);
  return recv_all(fd, s.data(), n);
}

// What a worker sent for one region: a mesh, or an InputError to throw.
struct Reply {
  std::uint64_t index = 0;
  std::optional<RegionMesh> mesh;
  std::optional<InputError> error;
};

std::optional<Reply> read_reply(int fd) {
  Reply r;
  std::uint8_t status = 0;
  if (!recv_all(fd, &r.index, sizeof r.index) || !recv_all(fd, &status, 1)) return std::nullopt;
  if (status == 1) {
    std::string file, key, problem;
    if (!read_string(fd, file) || !read_string(fd, key) || !read_string(fd, problem)) return std::nullopt;
    r.error.emplace(file, key, problem);
    return r;
  }
  if (status != 0) return std::nullopt;
  std::int64_t v[5];
  std::uint64_t nv = 0, nt = 0;
  if (!recv_all(fd, v, sizeof v) || !recv_all(fd, &nv, sizeof nv) || !recv_all(fd, &nt, sizeof nt)) return std::nullopt;
  if (nv > kMaxItems || nt > kMaxItems) return std::nullopt;
  RegionMesh m;
  m.triangles_tessellated = static_cast<std::size_t>(v[0]);
  m.booleans = static_cast<int>(v[1]);
  m.booleans_skipped = static_cast<int>(v[2]);
  m.booleans_failed = static_cast<int>(v[3]);
  m.closed = v[4] != 0;
  m.mesh.positions.resize(nv);
  m.mesh.triangles.resize(nt);
  for (auto& p : m.mesh.positions)
    if (!recv_all(fd, p.data(), 3 * sizeof(double))) return std::nullopt;
  for (auto& t : m.mesh.triangles)
    if (!recv_all(fd, t.data(), 3 * sizeof(int))) return std::nullopt;
  for (const auto& t : m.mesh.triangles)
    for (const int k : t)
      if (k < 0 || static_cast<std::uint64_t>(k) >= nv) return std::nullopt;
  r.mesh = std::move(m);
  return r;
}

// ---------------------------------------------------------------------------------
// Workers.

[[noreturn]] void worker_main(int fd, const std::function<RegionMesh(std::size_t)>& evaluate,
                              const WorkerLimits& limits) {
  if (limits.memory_bytes > 0) {
    // On top of what the process already maps (its parent's heap, thread stacks, a GL
    // driver's arenas), so the limit bounds what this worker's region adds.
    unsigned long long pages = 0;
    if (FILE* statm = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(statm, "%llu", &pages) != 1) pages = 0;
      std::fclose(statm);
    }
    const rlim_t cap_bytes = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + limits.memory_bytes;
    const rlimit cap{cap_bytes, cap_bytes};
    ::setrlimit(RLIMIT_AS, &cap);
  }
  std::uint64_t index = 0;
  while (recv_all(fd, &index, sizeof index)) {
    std::string frame;
    try {
      frame = encode(index, evaluate(static_cast<std::size_t>(index)));
    } catch (const InputError& e) {
      frame = encode(index, e);
    } catch (...) {
      ::_exit(3);  // out of memory, a kernel failure not turned into a result: the parent falls back
    }
    if (!send_all(fd, frame.data(), frame.size())) break;
  }
  ::_exit(0);  // no destructors or atexit handlers of the parent's objects
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  std::optional<std::size_t> task;
  Clock::time_point deadline;
};

std::optional<Worker> spawn(const std::function<RegionMesh(std::size_t)>& evaluate, const WorkerLimits& limits,
                            const std::vector<Worker>& others) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return std::nullopt;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    ::close(fds[0]);
    for (const Worker& w : others) ::close(w.fd);
    worker_main(fds[1], evaluate, limits);
  }
  ::close(fds[1]);
  Worker w;
  w.pid = pid;
  w.fd = fds[0];
  return w;
}

// Stops `w` (killing it if it is still running) and reaps it; returns why it ended
// when it was not asked to.
std::string stop(Worker& w, bool kill) {
  if (kill) ::kill(w.pid, SIGKILL);
  ::close(w.fd);
  int status = 0;
  while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  w.pid = -1;
  if (WIFSIGNALED(status) && WTERMSIG(status) != SIGKILL)
    return "the geometry kernel crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3) return "the geometry kernel failed (out of memory or an internal error)";
  return "its worker ended unexpectedly";
}

}  // namespace

std::vector<RegionMesh> evaluate_in_workers(std::size_t n, const std::function<RegionMesh(std::size_t)>& evaluate,
                                            const std::function<RegionMesh(std::size_t, const std::string&)>& fallback,
                                            const WorkerLimits& limits) {
  std::vector<RegionMesh> results(n);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i) queue.push_back(i);
  std::vector<Worker> workers;
  std::optional<InputError> error;
  const auto budget = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limits.seconds_per_region));
  const auto fail_task = [&](Worker& w, const std::string& why) {
    if (w.task && !error) results[*w.task] = fallback(*w.task, why);
    w.task.reset();
  };

  while (true) {
    // Keep `limits.workers` busy while regions are left (none are handed out once an
    // InputError has come back: the import is over).
    for (Worker& w : workers)
      if (!w.task && !queue.empty() && !error) {
        const std::uint64_t index = queue.front();
        if (!send_all(w.fd, &index, sizeof index)) continue;  // dead: noticed below by poll
        queue.pop_front();
        w.task = index;
        w.deadline = Clock::now() + budget;
      }
    while (!error && !queue.empty() && static_cast<int>(workers.size()) < std::max(1, limits.workers)) {
      std::optional<Worker> w = spawn(evaluate, limits, workers);
      if (!w) {  // no process to be had: evaluate here, without the kernel
        const std::size_t i = queue.front();
        queue.pop_front();
        results[i] = fallback(i, "no worker process could be started");
        continue;
      }
      const std::uint64_t index = queue.front();
      if (send_all(w->fd, &index, sizeof index)) {
        queue.pop_front();
        w->task = index;
        w->deadline = Clock::now() + budget;
      }
      workers.push_back(*w);
    }
    bool busy = false;
    for (const Worker& w : workers) busy = busy || w.task.has_value();
    if (!busy) break;

    std::vector<pollfd> fds;
    Clock::time_point first_deadline = Clock::time_point::max();
    for (const Worker& w : workers) {
      fds.push_back({w.fd, POLLIN, 0});
      if (w.task) first_deadline = std::min(first_deadline, w.deadline);
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(first_deadline - Clock::now()).count();
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(std::clamp<long long>(wait + 1, 0, 60000)));
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));

    for (std::size_t k = 0; k < workers.size(); ++k) {
      Worker& w = workers[k];
      if (w.pid < 0) continue;
      if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) {
        std::optional<Reply> reply = w.task ? read_reply(w.fd) : std::nullopt;
        if (reply && reply->index == *w.task) {
          if (reply->error) {
            if (!error) error = std::move(reply->error);
          } else {
            results[*w.task] = std::move(*reply->mesh);
          }
          w.task.reset();
          continue;
        }
        fail_task(w, stop(w, true));
      } else if (w.task && Clock::now() >= w.deadline) {
        stop(w, true);
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", limits.seconds_per_region);
        fail_task(w, std::string("its booleans did not finish within ") + seconds + " s");
      }
    }
    workers.erase(std::remove_if(workers.begin(), workers.end(), [](const Worker& w) { return w.pid < 0; }),
                  workers.end());
  }
  for (Worker& w : workers) stop(w, true);
  if (error) throw *error;
  return results;
}

}  // namespace mv::brlcad::detail
