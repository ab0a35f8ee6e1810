# A block of virtual-accelerometer samples, modelled on an LMS SCADAS acquisition block.
# header.stamp is the (sim) time of the first sample; sample k is at stamp + k / sample_rate.
std_msgs/Header header
float64 sample_rate                # Hz (SCADAS-like, default 2048)
uint64 first_sample_index          # index of the first sample since the start of the acquisition
ChannelInfo[] channels
uint32 samples_per_channel
float64[] data                     # channel-major: data[c * samples_per_channel + k], in channels[c].unit
