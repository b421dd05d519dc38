#pragma once
// Checkpoints of a FrameSession: its whole state between two pushes, so that a run
// killed later continues from the checkpoint with outputs bit-identical to a run never
// interrupted (docs/streaming.md, "Checkpoints"). The file (checkpoint_file.hpp) names
// the session options, input size, model configuration and a fingerprint of the
// weights; restoring it anywhere else is one CheckpointError naming what differs.
//
//   stream::save_checkpoint(*session, out);                       // between pushes
//   auto file = stream::read_checkpoint(in);
//   auto session = stream::restore_session(ctx, weights, file, expected);
//   for each later image: session->push(image) ...
#include <iosfwd>
#include <memory>
#include <optional>

#include "engine/stream/checkpoint_file.hpp"
#include "engine/stream/frame_session.hpp"

namespace longstream::stream {

// What a checkpoint was written with, besides the model.
struct CheckpointIdentity {
  SessionOptions options;
  int64_t height = 0, width = 0;
};

void save_checkpoint(const FrameSession& session, std::ostream& out);
CheckpointFile checkpoint_of(const FrameSession& session);

// Throws CheckpointError when the file lacks its identity.
CheckpointIdentity checkpoint_identity(const CheckpointFile& file);
// The first setting in which `file` (a checkpoint's) differs from `here`, named by its
// command-line option; empty when none does. `timestamps` (profiling only) may differ.
std::string identity_difference(const CheckpointIdentity& file, const CheckpointIdentity& here);

// A session continuing the checkpoint with `weights` (which must be the model it was
// written with) and, when given, `expected` options and size. Throws CheckpointError.
std::unique_ptr<FrameSession> restore_session(vk::Context& ctx, const model::DeviceWeights& weights,
                                              const CheckpointFile& file,
                                              const std::optional<CheckpointIdentity>& expected = std::nullopt);
std::unique_ptr<FrameSession> restore_session(vk::Context& ctx, const model::DeviceWeights& weights, std::istream& in,
                                              const std::optional<CheckpointIdentity>& expected = std::nullopt);

}  // namespace longstream::stream
