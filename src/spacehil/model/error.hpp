#pragma once
#include <stdexcept>
#include <string>

namespace spacehil {

// Thrown while building or loading a model (never inside the control loop). The message names
// the offending item (file, link, key) and what is wrong with it.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace spacehil
