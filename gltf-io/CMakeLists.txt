# gltf-io: glTF 2.0 (GLB / .gltf) to avateer's own mesh, morph-target, skin, node and animation
# types, and back to GLB. The only module that includes tinygltf (src/read_gltf.cpp, src/extensions.cpp);
# Debian's libtinygltf.so carries the implementation. The GLB writer emits its JSON itself.
avateer_module(gltf_io
  SOURCES
    src/accessors.cpp
    src/container.cpp
    src/document.cpp
    src/extensions.cpp
    src/geometry.cpp
    src/hierarchy.cpp
    src/read_gltf.cpp
    src/validate.cpp
    src/write_glb.cpp
  PUBLIC_DEPS avateer::data_schema Eigen3::Eigen
  PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
