#include "io/netcdf_thread.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace limbus::internal {
namespace {

// One worker, started at the first task and never stopped (held by a static
// that is never destroyed: no join at exit while another static's destructor
// might still want it).
class NetcdfThread {
 public:
  NetcdfThread() : worker_([this] { Loop(); }) { worker_.detach(); }

  bool OnIt() const { return std::this_thread::get_id() == id_; }

  void Run(const std::function<void()>& task) {
    std::exception_ptr error;
    bool done = false;
    std::unique_lock<std::mutex> lock(mutex_);
    queue_.push_back([&] {
      try {
        task();
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> g(mutex_);
      done = true;
      finished_.notify_all();
    });
    ready_.notify_one();
    finished_.wait(lock, [&] { return done; });
    if (error) std::rethrow_exception(error);
  }

 private:
  void Loop() {
    {
      std::lock_guard<std::mutex> g(mutex_);
      id_ = std::this_thread::get_id();
      started_ = true;
    }
    started_cv_.notify_all();
    for (;;) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty(); });
        task = std::move(queue_.front());
        queue_.pop_front();
      }
      task();
    }
  }

 public:
  void WaitStarted() {
    std::unique_lock<std::mutex> lock(mutex_);
    started_cv_.wait(lock, [&] { return started_; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_, finished_, started_cv_;
  std::deque<std::function<void()>> queue_;
  std::thread::id id_;
  bool started_ = false;
  std::thread worker_;
};

NetcdfThread& TheThread() {
  static NetcdfThread* thread = [] {
    auto* t = new NetcdfThread;
    t->WaitStarted();
    return t;
  }();
  return *thread;
}

}  // namespace

void RunOnNetcdfThread(const std::function<void()>& task) {
  NetcdfThread& t = TheThread();
  if (t.OnIt()) return task();
  t.Run(task);
}

}  // namespace limbus::internal
