# The programs Tonus installs (tools/cmake/TonusInstall.cmake) and tests (tests/install): each
# has --help and --version. tonus-bench exists only with Orocos KDL.
set(TONUS_PROGRAMS
  tonus tonus-calibration tonus-posture tonus-coactivation tonus-stiffness tonus-damping
  tonus-retuner tonus-robotsim tonus-replay tonus-record tonus-monitor tonus-dds-ping
  tonus-robotsim-demo tonus-bench tonus-myo tonus-myo-emulator tonus-viz)
