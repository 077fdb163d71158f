#pragma once
// Samples gathered on Fast DDS's receive thread for one consumer thread that sleeps until
// enough of them have arrived. grid_sim waits at every barrier for ~85 samples; woken by a
// WaitSet it woke once per sample and took every reader again each time (about 250
// wake-ups a step, ~90 readers each). With a Doorbell it sleeps until as many samples have
// arrived as participants are missing: the fewest that can complete the barrier.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <limits>
#include <mutex>
#include <utility>
#include <vector>

namespace gei::dds {

class Doorbell {
 public:
  // Receive side: `n` samples arrived.
  void ring(size_t n) {
    std::lock_guard<std::mutex> lock(mutex_);
    rung_ += n;
    if (rung_ >= wanted_) woken_.notify_one();
  }
  // Consumer: forget what rang so far; call it before taking the queues, so that a sample
  // arriving in between is counted (an early wake-up) rather than lost (a late one).
  void reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    rung_ = 0;
  }
  // Sleeps until `count` samples have rung since the last reset, or until `until`.
  void waitFor(size_t count, std::chrono::steady_clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    wanted_ = count;
    woken_.wait_until(lock, until, [&] { return rung_ >= wanted_; });
    wanted_ = std::numeric_limits<size_t>::max();
  }

 private:
  std::mutex mutex_;
  std::condition_variable woken_;
  size_t rung_ = 0;
  size_t wanted_ = std::numeric_limits<size_t>::max();
};

// A reader (Reader, HouseReader or AllHousesReader) whose samples wait in a queue filled
// on the receive thread, ringing `bell`; takeAll() never touches the DDS reader, so the
// consumer holds no reader lock (see Reader::onSamples).
template <class ReaderT>
class QueuedReader {
 public:
  using Sample = typename ReaderT::Sample;
  template <class... Args>
  explicit QueuedReader(Doorbell& bell, Args&&... reader_args) : reader_(std::forward<Args>(reader_args)...) {
    reader_.onSamples([this, &bell](std::vector<Sample> samples) {
      const size_t n = samples.size();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (auto& s : samples) queue_.push_back(std::move(s));
      }
      bell.ring(n);
    });
  }
  std::vector<Sample> takeAll() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(queue_, {});
  }
  ReaderT& reader() { return reader_; }

 private:
  std::mutex mutex_;
  std::vector<Sample> queue_;
  ReaderT reader_;  // declared last, destroyed first: no callback outlives the queue
};

}  // namespace gei::dds
