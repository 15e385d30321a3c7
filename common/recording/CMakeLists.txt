# Recordings (spec §5): Myo Data Capture CSV sets, robot-state CSV, rosbag2 bags (SQLite3 + CDR
# payloads), and the session synthesiser. Pure C++, no DDS.
tonus_library(NAME tonus_recording
  SOURCES row_reader.cpp myo_csv.cpp robot_state_csv.cpp bag.cpp synthesis.cpp
  DEPS tonus_core tonus_arm Eigen3::Eigen SQLite::SQLite3 yaml-cpp)
tonus_test(NAME recording_test SOURCES myo_csv_test.cpp bag_test.cpp DEPS tonus_recording)
tonus_test(NAME recording_synthesis_test SOURCES synthesis_test.cpp DEPS tonus_recording)
