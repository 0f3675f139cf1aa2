// render/src/handle_pool.h — slots with generation counters behind the typed handles of handles.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/render/handles.h"

namespace avateer::render::detail {

// Slots hold a T each. A handle {id, generation} names slot id - 1 while that slot is alive and
// still at that generation. Freeing a slot bumps its generation; allocation re-uses freed slots
// first (most recently freed first). A slot whose generation would wrap around is retired.
template <class HandleType, class T>
class HandlePool {
 public:
  HandleType allocate(T value) {
    std::uint32_t index;
    if (!free_.empty()) {
      index = free_.back();
      free_.pop_back();
    } else {
      index = static_cast<std::uint32_t>(slots_.size());
      slots_.push_back(Slot{});
    }
    Slot& s = slots_[index];
    s.value = std::move(value);
    ++alive_;
    return HandleType{index + 1, s.generation};
  }

  // The slot's value, or an Error (kInvalid) from `source` about `field` saying why not. Takes C
  // strings so that the success path (every draw) allocates nothing.
  Result<T*> get(HandleType h, const char* source, const char* field) {
    if (h.id == 0) return Error(ErrorKind::kInvalid, source, field, "the handle is empty (id 0): nothing was created");
    if (h.id > slots_.size()) {
      return Error(ErrorKind::kInvalid, source, field,
                   "handle " + to_string(h) + " names no slot (this device has " + std::to_string(slots_.size()) +
                       "): it belongs to another device, or was never made");
    }
    Slot& s = slots_[h.id - 1];
    if (!s.value || s.generation != h.generation) {
      return Error(ErrorKind::kInvalid, source, field,
                   "handle " + to_string(h) + " is stale: its resource was destroyed (slot " + std::to_string(h.id) + " is now at generation " +
                       std::to_string(s.generation) + (s.value ? ", re-used" : ", free") + ")");
    }
    return &*s.value;
  }

  bool alive(HandleType h) const {
    return h.id != 0 && h.id <= slots_.size() && slots_[h.id - 1].value && slots_[h.id - 1].generation == h.generation;
  }

  // Frees a slot known to be alive (check with get() first).
  void release(HandleType h) {
    Slot& s = slots_[h.id - 1];
    s.value.reset();
    --alive_;
    if (s.generation == UINT32_MAX) return;  // retired: never handed out again
    ++s.generation;
    free_.push_back(h.id - 1);
  }

  std::size_t alive_count() const { return alive_; }

  // Calls f(slot_index, value) for every alive slot.
  template <class F>
  void for_each(F&& f) {
    for (std::uint32_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].value) f(i, *slots_[i].value);
    }
  }

 private:
  struct Slot {
    std::uint32_t generation = 1;
    std::optional<T> value;
  };
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_;
  std::size_t alive_ = 0;
};

}  // namespace avateer::render::detail
