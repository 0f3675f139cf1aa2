// avateer/tracker/model_path.h — where a trained face model lives when no one names one.
//
// avateer-track without --model uses the model at default_face_model_path() when that file
// exists (scripts/demo trains a dense model and installs it there), and otherwise the embedded
// default (dlib's 68 points densified by the template fit). It prints which.
//
// The path, first that applies:
//   1. $AVATEER_FACE_MODEL, when set and not empty (a file path);
//   2. $XDG_DATA_HOME/avateer/face.avtm, when XDG_DATA_HOME is set, absolute;
//   3. $HOME/.local/share/avateer/face.avtm (the XDG default), when HOME is set;
//   4. none (an empty path).
// No model trained on ../shared/data is shipped: its licence is research only, so the file is
// always the user's own (or the demo's) training.
//
// Thread safety: reads the environment (std::getenv); do not call while another thread changes it.
// Tests: tests/tracker/model_path_test.cpp.
#pragma once

#include <filesystem>

namespace avateer::tracker {

inline constexpr const char* kFaceModelEnv = "AVATEER_FACE_MODEL";

std::filesystem::path default_face_model_path();

}  // namespace avateer::tracker
