# The generated default template (default_template.h) and the blendshape generator
# (auto_blendshapes.h).
avateer_test(default_template LABELS unit
  SOURCES default_template_test.cpp auto_blendshapes_test.cpp
  LIBS avateer::blendshapes)
avateer_test(default_template_gl LABELS gl
  SOURCES default_template_gl_test.cpp
  LIBS avateer::blendshapes avateer::render)
