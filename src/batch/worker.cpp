#include "batch/worker.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace ibvs::batch {

std::string ToRequestLine(const RunRequest& r) {
  const nlohmann::ordered_json j = {
      {"scenario", r.scenario}, {"sets", r.sets}, {"out", r.out_dir}, {"log", r.log_path}};
  return j.dump() + "\n";
}

RunRequest ParseRequestLine(const std::string& line) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("request is not JSON: ") + e.what());
  }
  auto text = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_string()) {
      throw std::invalid_argument(std::string("request key '") + key + "': expected a string");
    }
    return j[key].get<std::string>();
  };
  RunRequest r;
  r.scenario = text("scenario");
  r.out_dir = text("out");
  r.log_path = text("log");
  if (!j.contains("sets") || !j["sets"].is_array()) {
    throw std::invalid_argument("request key 'sets': expected a list of strings");
  }
  for (const auto& s : j["sets"]) {
    if (!s.is_string()) throw std::invalid_argument("request key 'sets': expected strings");
    r.sets.push_back(s.get<std::string>());
  }
  return r;
}

namespace {

/// Points fd `target` at `source` (both stdio streams flushed first, so nothing written for
/// one run lands in another's log).
void Redirect(int source, int target) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::cout.flush();
  ::dup2(source, target);
}

}  // namespace

int ServeRuns(const std::function<int(const RunRequest&)>& run_one) {
  // Replies go to the stdout the batch gave us; fd 1 itself is each run's log.
  const int reply_fd = ::dup(STDOUT_FILENO);
  const int batch_stderr = ::dup(STDERR_FILENO);
  const int dev_null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (reply_fd < 0 || batch_stderr < 0 || dev_null < 0) {
    std::perror("ibvs worker: dup");
    return 2;
  }
  ::fcntl(reply_fd, F_SETFD, FD_CLOEXEC);
  ::fcntl(batch_stderr, F_SETFD, FD_CLOEXEC);
  Redirect(dev_null, STDOUT_FILENO);

  std::string line;
  while (std::getline(std::cin, line)) {
    RunRequest request;
    try {
      request = ParseRequestLine(line);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "ibvs worker: %s\n", e.what());
      return 2;
    }
    // The run's own output goes to its log, exactly as `ibvs run`'s would.
    const int log =
        ::open(request.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    int rc = 2;
    if (log >= 0) {
      Redirect(log, STDOUT_FILENO);
      Redirect(log, STDERR_FILENO);
      ::close(log);
      rc = run_one(request);
      Redirect(dev_null, STDOUT_FILENO);
      Redirect(batch_stderr, STDERR_FILENO);
    } else {
      std::fprintf(stderr, "ibvs worker: cannot write '%s'\n", request.log_path.c_str());
    }
    const std::string reply =
        rc == kRespawnWorker ? "respawn\n" : "done " + std::to_string(rc) + "\n";
    if (::write(reply_fd, reply.data(), reply.size()) != static_cast<ssize_t>(reply.size()) ||
        rc == kRespawnWorker) {
      return 0;  // the batch is gone, or wants a new worker for this request
    }
  }
  return 0;
}

}  // namespace ibvs::batch
