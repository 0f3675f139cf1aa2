# numerics: the small pieces of arithmetic that modules with no other common ground share: the 2D
# similarity fit (ASM search and training, Algorithm 2, the landmark filter) and the One Euro
# filter (the tracker's landmarks, the retargeter's rotations). Above data-schema, below
# blendshapes, tracker and avatar-runtime.
avateer_module(numerics
  SOURCES src/similarity_2d.cpp src/one_euro.cpp
  PUBLIC_DEPS avateer::data_schema Eigen3::Eigen)
