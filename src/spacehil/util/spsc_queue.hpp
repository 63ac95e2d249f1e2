#pragma once
// Bounded single-producer single-consumer lock-free ring buffer (the control loop's path to the
// log writer thread).
//
// - One thread calls try_push(), one other thread calls try_pop()/pop_bulk(); no other use.
// - Capacity is a power of two (the requested minimum rounded up); every slot is usable.
// - Storage is allocated (and written once, so its pages are resident) in the constructor;
//   try_push() and try_pop() never allocate, lock, block or make system calls. try_push()
//   returns false when the queue is full and leaves the queue unchanged.
// - head/tail are monotonically increasing 64-bit counters (index = counter & mask), published
//   with release stores and read with acquire loads. Each side keeps a cached copy of the other
//   side's counter, so the shared cache line is touched only when the cached copy says full or
//   empty. Producer-owned and consumer-owned data live on separate cache lines.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace spacehil {

// 128 rather than 64: x86 prefetches cache lines in adjacent pairs.
inline constexpr std::size_t kQueueCacheLine = 128;

template <class T>
class SpscQueue {
  static_assert(std::is_nothrow_copy_assignable_v<T> && std::is_default_constructible_v<T>,
                "SpscQueue<T>: T must be default constructible and nothrow copy assignable");

 public:
  static constexpr std::size_t kMaxCapacity = std::size_t{1} << 40;

  // Capacity: min_capacity rounded up to a power of two. Throws std::invalid_argument for 0 or
  // more than kMaxCapacity, std::bad_alloc when the storage cannot be had.
  explicit SpscQueue(std::size_t min_capacity)
      : capacity_(checked_capacity(min_capacity)),
        mask_(capacity_ - 1),
        storage_(new T[capacity_]()) {}

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const noexcept { return capacity_; }

  // Producer only. False (queue unchanged) when full.
  bool try_push(const T& value) noexcept {
    const std::uint64_t tail = producer_.tail.load(std::memory_order_relaxed);
    if (tail - producer_.cached_head >= capacity_) {
      producer_.cached_head = consumer_.head.load(std::memory_order_acquire);
      if (tail - producer_.cached_head >= capacity_) return false;
    }
    storage_[tail & mask_] = value;
    producer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_relaxed);
    if (head == consumer_.cached_tail) {
      consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
      if (head == consumer_.cached_tail) return false;
    }
    out = storage_[head & mask_];
    consumer_.head.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. Moves up to max_items of the oldest items to out[0..), returns how many.
  std::size_t pop_bulk(T* out, std::size_t max_items) noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_relaxed);
    consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
    const std::size_t available = static_cast<std::size_t>(consumer_.cached_tail - head);
    const std::size_t n = std::min(available, max_items);
    const std::size_t first = static_cast<std::size_t>(head & mask_);
    const std::size_t part1 = std::min(n, capacity_ - first);
    std::copy(storage_.get() + first, storage_.get() + first + part1, out);
    std::copy(storage_.get(), storage_.get() + (n - part1), out + part1);
    consumer_.head.store(head + n, std::memory_order_release);
    return n;
  }

  // Either side (a snapshot that may be stale by the time it is used).
  std::size_t size_approx() const noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_acquire);
    const std::uint64_t tail = producer_.tail.load(std::memory_order_acquire);
    return tail >= head ? static_cast<std::size_t>(tail - head) : 0;
  }
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  static std::size_t checked_capacity(std::size_t min_capacity) {
    if (min_capacity == 0 || min_capacity > kMaxCapacity) {
      throw std::invalid_argument("SpscQueue: capacity must be in [1, 2^40], got " +
                                  std::to_string(min_capacity));
    }
    return std::bit_ceil(min_capacity);
  }

  struct alignas(kQueueCacheLine) ProducerSide {
    std::atomic<std::uint64_t> tail{0};  // next slot to write; written by the producer only
    std::uint64_t cached_head = 0;       // producer's last view of consumer_.head
  };
  struct alignas(kQueueCacheLine) ConsumerSide {
    std::atomic<std::uint64_t> head{0};  // next slot to read; written by the consumer only
    std::uint64_t cached_tail = 0;       // consumer's last view of producer_.tail
  };
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free);

  // Read-only after construction, shared by both sides (own cache line through the alignment
  // of the members that follow).
  const std::size_t capacity_;
  const std::size_t mask_;
  const std::unique_ptr<T[]> storage_;
  ProducerSide producer_;
  ConsumerSide consumer_;
};

}  // namespace spacehil
