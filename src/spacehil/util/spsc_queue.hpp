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
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace spacehil {

// 128 rather than 64: x86 prefetches cache lines in adjacent pairs.
inline constexpr std::size_t kQueueCacheLine = 128;

namespace detail {

// The head/tail counters of both queues below: slot indices, fullness and emptiness.
class SpscCounters {
 public:
  static constexpr std::size_t kMaxCapacity = std::size_t{1} << 40;

  explicit SpscCounters(std::size_t min_capacity)
      : capacity_(checked_capacity(min_capacity)), mask_(capacity_ - 1) {}

  std::size_t capacity() const noexcept { return capacity_; }

  // Producer: the slot to write next, or false when full. publish() after writing it.
  bool reserve(std::size_t& slot) noexcept {
    const std::uint64_t tail = producer_.tail.load(std::memory_order_relaxed);
    if (tail - producer_.cached_head >= capacity_) {
      producer_.cached_head = consumer_.head.load(std::memory_order_acquire);
      if (tail - producer_.cached_head >= capacity_) return false;
    }
    slot = static_cast<std::size_t>(tail & mask_);
    return true;
  }
  void publish() noexcept {
    producer_.tail.store(producer_.tail.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  // Consumer: up to max_items readable slots from `first` (wrapping past capacity() - 1),
  // how many; consume(n) after reading them. `fresh`: look at the producer's counter even
  // when the cached one says there are some.
  std::size_t readable(std::size_t& first, std::size_t max_items, bool fresh) noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_relaxed);
    if (fresh || head == consumer_.cached_tail)
      consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
    first = static_cast<std::size_t>(head & mask_);
    return std::min(static_cast<std::size_t>(consumer_.cached_tail - head), max_items);
  }
  void consume(std::size_t n) noexcept {
    consumer_.head.store(consumer_.head.load(std::memory_order_relaxed) + n, std::memory_order_release);
  }

  // Either side (a snapshot that may be stale by the time it is used).
  std::size_t size_approx() const noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_acquire);
    const std::uint64_t tail = producer_.tail.load(std::memory_order_acquire);
    return tail >= head ? static_cast<std::size_t>(tail - head) : 0;
  }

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
  ProducerSide producer_;
  ConsumerSide consumer_;
};

}  // namespace detail

template <class T>
class SpscQueue {
  static_assert(std::is_nothrow_copy_assignable_v<T> && std::is_default_constructible_v<T>,
                "SpscQueue<T>: T must be default constructible and nothrow copy assignable");

 public:
  static constexpr std::size_t kMaxCapacity = detail::SpscCounters::kMaxCapacity;

  // Capacity: min_capacity rounded up to a power of two. Throws std::invalid_argument for 0 or
  // more than kMaxCapacity, std::bad_alloc when the storage cannot be had.
  explicit SpscQueue(std::size_t min_capacity)
      : counters_(min_capacity), storage_(new T[counters_.capacity()]()) {}

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const noexcept { return counters_.capacity(); }

  // Producer only. False (queue unchanged) when full.
  bool try_push(const T& value) noexcept {
    std::size_t slot = 0;
    if (!counters_.reserve(slot)) return false;
    storage_[slot] = value;
    counters_.publish();
    return true;
  }

  // Consumer only. False when empty.
  bool try_pop(T& out) noexcept {
    std::size_t first = 0;
    if (counters_.readable(first, 1, false) == 0) return false;
    out = storage_[first];
    counters_.consume(1);
    return true;
  }

  // Consumer only. Moves up to max_items of the oldest items to out[0..), returns how many.
  std::size_t pop_bulk(T* out, std::size_t max_items) noexcept {
    std::size_t first = 0;
    const std::size_t n = counters_.readable(first, max_items, true);
    const std::size_t part1 = std::min(n, capacity() - first);
    std::copy(storage_.get() + first, storage_.get() + first + part1, out);
    std::copy(storage_.get(), storage_.get() + (n - part1), out + part1);
    counters_.consume(n);
    return n;
  }

  std::size_t size_approx() const noexcept { return counters_.size_approx(); }
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  detail::SpscCounters counters_;
  const std::unique_ptr<T[]> storage_;
};

// The same queue of fixed-size byte slots whose size is known only at run time (the run log's
// records packed to the columns a log has): the producer fills a slot in place.
class SpscSlotQueue {
 public:
  // slot_bytes > 0, rounded up to a multiple of 8 (slots stay 8-byte aligned).
  SpscSlotQueue(std::size_t min_capacity, std::size_t slot_bytes)
      : counters_(min_capacity),
        slot_bytes_(checked_slot(slot_bytes)),
        storage_(new std::uint64_t[counters_.capacity() * slot_bytes_ / 8]()) {}

  SpscSlotQueue(const SpscSlotQueue&) = delete;
  SpscSlotQueue& operator=(const SpscSlotQueue&) = delete;

  std::size_t capacity() const noexcept { return counters_.capacity(); }
  std::size_t slot_bytes() const noexcept { return slot_bytes_; }

  // Producer only: fill(unsigned char* slot) writes the slot's slot_bytes(). False (fill not
  // called, queue unchanged) when full.
  template <class Fill>
  bool try_push(Fill&& fill) noexcept {
    std::size_t slot = 0;
    if (!counters_.reserve(slot)) return false;
    fill(bytes() + slot * slot_bytes_);
    counters_.publish();
    return true;
  }

  // Consumer only. Copies up to max_items of the oldest slots to out (max_items *
  // slot_bytes() bytes), returns how many.
  std::size_t pop_bulk(unsigned char* out, std::size_t max_items) noexcept {
    std::size_t first = 0;
    const std::size_t n = counters_.readable(first, max_items, true);
    const std::size_t part1 = std::min(n, capacity() - first);
    if (part1 > 0) std::memcpy(out, bytes() + first * slot_bytes_, part1 * slot_bytes_);
    if (n > part1) std::memcpy(out + part1 * slot_bytes_, bytes(), (n - part1) * slot_bytes_);
    counters_.consume(n);
    return n;
  }

  std::size_t size_approx() const noexcept { return counters_.size_approx(); }
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  static std::size_t checked_slot(std::size_t slot_bytes) {
    if (slot_bytes == 0) throw std::invalid_argument("SpscSlotQueue: slot size must be positive");
    return (slot_bytes + 7) / 8 * 8;
  }
  unsigned char* bytes() const noexcept { return reinterpret_cast<unsigned char*>(storage_.get()); }

  detail::SpscCounters counters_;
  const std::size_t slot_bytes_;
  const std::unique_ptr<std::uint64_t[]> storage_;
};

}  // namespace spacehil
