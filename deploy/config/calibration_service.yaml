# tonus-calibration (services/calibration, docs/services-sensing.md): publishes the calibration
# file on rt/tonus/calibration (reliable, transient local). Every field is optional.

# The calibration YAML (tonus-calibration/1). "" = deploy/config/calibration.yaml of the source
# tree; --calibration FILE overrides both. Relative paths are relative to the working directory.
calibration_file: ""
poll_s: 1.0  # s, how often the file's modification time is checked (re-published on change)
