# A block of microphone samples, interleaved when channels > 1.
std_msgs/Header header        # stamp of the first sample
uint32 sample_rate            # Hz
uint8 channels
int16[] samples               # signed 16-bit PCM
