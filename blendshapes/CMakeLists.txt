# blendshapes: the face template — loading (glTF via gltf-io, OBJ), topology and symmetry
# (OpenMesh), posing and projection, flipping, the Ceres fit to sparse points, the paper's
# Algorithm 2 (reconstruct_face.cpp), and the generated default template.
# OpenMesh and Ceres are included from here only. Sources: every src/*.cpp.
file(GLOB blendshapes_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
avateer_module(blendshapes
  SOURCES ${blendshapes_sources}
  PUBLIC_DEPS avateer::data_schema avateer::numerics Eigen3::Eigen
  PRIVATE_DEPS avateer::gltf_io OpenMeshCore Ceres::ceres)
