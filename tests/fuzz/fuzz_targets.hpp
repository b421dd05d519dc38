#pragma once
// One entry function per parser of untrusted input. The libFuzzer executables
// (fuzz_main.cpp) and the host test that replays tests/fuzz/seeds/ and
// tests/fuzz/regressions/ (tests/host/fuzz_regression_test.cpp) call the same functions.
//
// Contract of every entry: it returns true when the parser accepted the input, false
// when the parser rejected it with its own documented error type (CheckpointError,
// SafetensorsError, ConfigError, CalibrationError, CheckpointError; std::runtime_error for the eval readers). It throws
// InvariantError when the parser accepted the input but broke one of its guarantees (a
// view outside the input, a round trip that changes the value, ...). Anything else
// escaping -- another exception type, a crash, a sanitizer report, a leak -- is a bug
// in the parser.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace longstream::fuzz {

class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

bool safetensors_header(const uint8_t* data, size_t size);  // weights::SafetensorsFile::from_memory
bool torch_pickle(const uint8_t* data, size_t size);        // convert::unpickle on raw data.pkl bytes
bool torch_checkpoint(const uint8_t* data, size_t size);    // whole .pt: ZIP, pickle, state dict, tensor copy
bool model_config(const uint8_t* data, size_t size);        // weights::ModelConfig::parse + to_json round trip
// `longstream eval`'s ground truth: data[0] % 6 picks read_trajectory (0 w2c, 1 kitti,
// 2 tum), read_ply (3), read_npy (4), or (5) a predicted depth .npy through the dataset
// evaluation (grid, depth metrics, GT cloud); the rest is the file. Errors:
// std::runtime_error (and std::invalid_argument for sizes without an evaluation grid).
bool eval_inputs(const uint8_t* data, size_t size);
// --calibration files (pose::parse_calibration) and the --intrinsics list, then the
// plausibility check and the mapping to model pixels. Errors: CalibrationError.
bool calibration_file(const uint8_t* data, size_t size);
// Session checkpoints' container (stream::decode_checkpoint), as given and with its
// CRC-32 made right. Errors: stream::CheckpointError.
bool checkpoint_file(const uint8_t* data, size_t size);

}  // namespace longstream::fuzz
