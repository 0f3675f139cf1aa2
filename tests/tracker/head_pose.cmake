# Head pose by solvePnP against the face template (tracker/head_pose.h).
avateer_test(tracker_head_pose LABELS unit
  SOURCES head_pose_test.cpp
  LIBS avateer::tracker avateer::blendshapes opencv_calib3d)
