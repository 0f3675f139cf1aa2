// A template argument of the programs: "default" is the embedded default template; anything else
// a manifest or mesh (`mesh`, when not empty: the manifest's mesh stored elsewhere).
#pragma once

#include <string>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::apps {

Result<face::FaceTemplate> load_template_arg(const std::string& path, const std::string& mesh = {});

}  // namespace avateer::apps
