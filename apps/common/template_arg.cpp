#include "template_arg.h"

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/template_io.h"

namespace avateer::apps {

Result<face::FaceTemplate> load_template_arg(const std::string& path, const std::string& mesh) {
  if (path == "default") return face::generate_default_template();
  face::LoadOptions o;
  if (!mesh.empty()) o.mesh = std::filesystem::path(mesh);
  return face::load_template(path, o);
}

}  // namespace avateer::apps
