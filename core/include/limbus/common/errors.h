// limbus/common/errors.h -- the two kinds of failure a caller must tell apart.
//
// InputError: bad input from a file or option the user gave (metadata,
// scenario, image, observations, report); the message names the file, the
// field and the expected range. The CLI exits with status 2.
// DiskPipelineError: the input is well formed but the disk method cannot
// handle it (no disk, disk out of frame, night, too few edge points). The CLI
// exits with status 3.
#pragma once

#include <stdexcept>

namespace limbus {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DiskPipelineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace limbus
