# EMG co-activation (spec §2.5): Butterworth biquads, envelopes, MVC calibration, eq. 3.20 / 4.6.
tonus_library(NAME tonus_emg
  SOURCES biquad.cpp envelope.cpp coactivation.cpp calibration.cpp myo_readings.cpp
    session_calibration.cpp
  DEPS tonus_core)
tonus_test(NAME emg_test
  SOURCES biquad_test.cpp coactivation_test.cpp myo_readings_test.cpp
  DEPS tonus_emg)
tonus_test(NAME emg_recordings_test SOURCES recordings_test.cpp DEPS tonus_emg)
