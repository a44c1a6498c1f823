# The webcam microphone and the sound detector (Sect. 6.1: "sound detection is based on pitch
# thresholding"; the sound-makers have coins inside). Every detector value is a parameter of
# the sound_detector node and can be changed while it runs.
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
  min_duration: 0.09    # s: shorter bursts (claps, clicks) are not events
  max_duration: 3.0     # s: a longer sound is reported and the floor allowed to adapt
  hangover: 0.1         # s: gaps between coin impacts shorter than this do not end an event
  refractory: 0.5       # s after an event in which nothing new starts: one rattle, one event
  floor_rise: 3.0       # dB/s: how fast the noise floor may climb (it falls at once)
  min_level_dbfs: -75.0 # band level below which nothing is an event (digital silence)
  min_impact_crest: 8.0 # the loudest 4 ms of an event must hold this times its median band energy (impacts)
  impact_window: 0.004  # s
  min_peak_band_fraction: 0.8  # and one block of it must have this share of its power in the band
