# The webcam microphone and the sound detector (Sect. 6.1: "sound detection is based on pitch
# thresholding"; the sound-makers have coins inside). Every detector value is a parameter of
# the sound_detector node and can be changed while it runs; playmates.perception.sound and
# docs/perception.md explain them. The strike, flatness and clipping values were chosen on
# playmates_sim.corpus sound corpora (seeds 1, 3-6) for no false alarm on speech, loud speech,
# shouting, claps, knocks, servo whine and fans; docs/perception.md has the figures.
microphone:
  device: ""            # sounddevice device name (substring) or index; "" = the default input
  sample_rate: 16000    # Hz
  channels: 1
  block_size: 512       # samples per playmates_msgs/AudioChunk (32 ms at 16 kHz)
detector:
  block_size: 512       # analysis block, samples (onset times are good to one block)
  band: [2500.0, 7000.0]  # Hz: the coins' metallic partials ("pitch band")
  threshold_db: 10.0    # band level above the adaptive noise floor
  min_band_fraction: 0.4  # share of the power above low_cut that lies in the band (the pitch test)
  low_cut: 150.0        # Hz: rumble below this is ignored by the pitch test
  min_duration: 0.06    # s: shorter bursts (claps, clicks) are not events
  max_duration: 3.0     # s: a longer sound is reported and the floor allowed to adapt
  hangover: 0.1         # s: gaps between coin impacts shorter than this do not end an event
  refractory: 0.6       # s after an event in which nothing new starts: one rattle (up to 0.7 s), one event
  floor_rise: 3.0       # dB/s: how fast the noise floor may climb (it falls at once)
  min_level_dbfs: -75.0 # band level below which nothing is an event (digital silence)
  min_impact_crest: 10.0 # the loudest 4 ms of an event must hold this times its median band energy (impacts)
  impact_window: 0.004  # s
  min_peak_band_fraction: 0.8  # and one block of it must have this share of its power in the band
  min_impacts: 1        # strikes: 4 ms band energy rising impact_rise times over its least in impact_span before
  impact_rise: 8.0
  impact_span: 0.02     # s
  max_flatness: 0.22    # median spectral flatness in the band (0.56 for a hiss; ringing metal is tonal) ...
  flatness_slope: 1.0   # ... allowed this much higher per unit of peak band fraction above 0.9 ...
  flatness_per_decade: 0.12  # ... and this much per decade of crest above min_impact_crest
  clipped_flatness: 0.2 # max_flatness for an event with clipped samples (shouting clips too)
  clip_level: 0.98      # share of full scale from which a sample counts as clipped
