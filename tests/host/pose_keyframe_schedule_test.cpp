// Forced keyframes (a live source's reconnect after a long gap): they join the fixed
// stride's keyframes, the frames after them reference them, and without any the schedule
// is the official fixed one.
#include <gtest/gtest.h>

#include <stdexcept>

#include "engine/pose/keyframe_schedule.hpp"

namespace longstream::pose {
namespace {

TEST(PoseKeyframes, NothingForcedIsTheFixedSchedule) {
  KeyframeSchedule fixed(4), restored(4, {});
  EXPECT_TRUE(restored.forced().empty());
  EXPECT_EQ(restored.keyframe_flags(40), fixed.keyframe_flags(40));
  EXPECT_EQ(restored.references(40), fixed.references(40));
}

TEST(PoseKeyframes, AForcedKeyframeIsReferencedUntilTheNextKeyframe) {
  KeyframeSchedule k(4);
  k.force_keyframe(6);
  // Keyframes 0, 4, 6 (forced), 8, 12, ...: the grid goes on unchanged.
  EXPECT_EQ(k.keyframe_flags(13), (std::vector<int32_t>{1, 0, 0, 0, 1, 0, 1, 0, 1, 0, 0, 0, 1}));
  // The forced keyframe references the previous keyframe; later frames reference it
  // until the next fixed keyframe, which references it too.
  EXPECT_EQ(k.references(13), (std::vector<int64_t>{0, 0, 0, 0, 0, 4, 4, 6, 6, 8, 8, 8, 8}));
  EXPECT_EQ(k.forced(), (std::vector<int64_t>{6}));
}

TEST(PoseKeyframes, ForcingAFixedKeyframeChangesNothing) {
  KeyframeSchedule k(4);
  k.force_keyframe(8);
  EXPECT_TRUE(k.forced().empty());
  EXPECT_EQ(k.references(20), KeyframeSchedule(4).references(20));
}

TEST(PoseKeyframes, SeveralForcedKeyframesAndARestoredSchedule) {
  KeyframeSchedule k(8);
  for (int64_t f : {3, 5, 21}) k.force_keyframe(f);
  EXPECT_EQ(k.forced(), (std::vector<int64_t>{3, 5, 21}));
  EXPECT_EQ(k.reference(4), 3);
  EXPECT_EQ(k.reference(5), 3);
  EXPECT_EQ(k.reference(6), 5);
  EXPECT_EQ(k.reference(8), 5);
  EXPECT_EQ(k.reference(9), 8);
  EXPECT_EQ(k.reference(21), 16);
  EXPECT_EQ(k.reference(22), 21);
  EXPECT_EQ(k.reference(25), 24);
  // A checkpoint's forced() rebuilds the same schedule.
  KeyframeSchedule restored(8, k.forced());
  EXPECT_EQ(restored.keyframe_flags(40), k.keyframe_flags(40));
  EXPECT_EQ(restored.references(40), k.references(40));
}

TEST(PoseKeyframes, ForcedKeyframesComeInIncreasingOrder) {
  KeyframeSchedule k(4);
  k.force_keyframe(5);
  EXPECT_THROW(k.force_keyframe(5), std::invalid_argument);
  EXPECT_THROW(k.force_keyframe(2), std::invalid_argument);
  EXPECT_THROW(k.force_keyframe(-1), std::invalid_argument);
  EXPECT_THROW(KeyframeSchedule(4, {3, 2}), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::pose
