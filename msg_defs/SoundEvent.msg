# A detected sound: energy in the pitch band above the noise floor for long enough.
std_msgs/Header header        # stamp is the onset
float32 duration              # s
float32 pitch                 # Hz, dominant frequency within the band
float32 level                 # dBFS of the band energy
float32 snr                   # dB above the adaptive noise floor
