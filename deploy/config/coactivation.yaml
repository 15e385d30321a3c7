# tonus-coactivation (services/coactivation, docs/services-sensing.md): myo/emg -> arm/coactivation.
# Every field is optional; the values here are the defaults. Unknown keys are errors.

# emg::CoactivationConfig (common/emg/coactivation.hpp, docs/emg.md for the reasons).
emg:
  envelope:
    sample_rate_hz: 200  # Hz, Myo raw EMG rate
    highpass_hz: 20      # Hz, offset and motion artefacts out (usual sEMG lower corner)
    lowpass_hz: 3        # Hz, envelope bandwidth (~75 ms delay)
  # biceps_channel / triceps_channel (0-based Myo channels) are not set here: the library's
  # defaults 7 (emg8) / 0 (emg1) are the shipped recording's two most active channels (the
  # bundled session's biceps and triceps, docs/emg.md); a subject's own come from `tonus mvc`
  # into the calibration file's emg:, which tonus-coactivation --calibration FILE uses.
  mvc_biceps: 30   # counts, envelope at MVC: used with mvc.mode fixed only
  mvc_triceps: 30  # counts, idem
  rest_biceps: 0   # counts, envelope at rest removed in quadrature: used with rest.from_window
  rest_triceps: 0  # false only (0: no floor)
  window_samples: 40  # samples of the eq. 3.20 window (0.2 s)
  coc_window_samples: 200  # samples of the COC means (eq. 4.6, 1 s: 0.2 s reads ~12 % low)
  settle_s: 0.5       # s invalid after a (re)start (low-pass settling)
  max_gap_s: 0.05     # s, a larger stamp step restarts the filters
  level:
    low_mid_p: 0.3     # p boundary low|mid (both at 15 % MVC: midway between rest and 25-30 %)
    mid_high_p: 1.0    # p boundary mid|high (both at 50 % MVC)
    hysteresis_p: 0.1  # full dead-band width around each boundary

mvc:
  mode: window   # window: from the session's MVC phase below | fixed: emg.mvc_biceps/triceps |
                 # calibration: MVC and rest floor of --calibration FILE's emg: (tonus mvc)
  start_s: 3.0   # s after the first EMG sample: MVC phase start (synthesiser: 3 s hold first)
  end_s: 5.0     # s after the first EMG sample: MVC phase end (2 s); live, every sample
                 # until then is published invalid as it comes; --lossless: nothing before
                 # it, then every sample from the first (buffered) on
  lead_s: 1.0    # s before start_s run through the filters to settle them, then skipped
  edge_s: 0.25   # s at the start of the MVC phase also skipped (the envelope's rise)
                 # The MVC is the mean envelope over the window (emg::ComputeMvc, docs/emg.md):
                 # p averaged over the MVC phase is 2 by construction (spec §2.5: p = 2m)

rest:
  from_window: true  # rest floor = mean envelope over [start_s, end_s) (the synthesiser's
                     # calibration hold is at rest), removed in quadrature: relaxed -> p = 0 = p0
  start_s: 1.0       # s after the first EMG sample (filters run from the first; 1 s settling)
  end_s: 3.0         # s after the first EMG sample, <= mvc.start_s
  quantile: 0.95     # floor = this quantile of the rest envelope (the mean would leave half of
                     # its fluctuation: p 0.05 at rest instead of ~0.01)

armband: 0  # EmgSample.armband processed: 0 upper arm (biceps/triceps); others are ignored
