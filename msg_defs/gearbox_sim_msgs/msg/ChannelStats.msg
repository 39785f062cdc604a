# Per-channel statistics of one signal chunk, one message per chunk. Each channel
# is a struct with named fields, so plotting tools select it by name, e.g.
# Foxglove: /gearbox/stats.channels[:]{name=="sensor1_x"}.rms

# stamp: time of the FIRST sample of the chunk (as the SignalChunk's);
# frame_id: that of the chunk.
std_msgs/Header header

# first_sample_index and samples_per_channel of the chunk the statistics are of.
uint64 first_sample_index
uint32 samples_per_channel
# id of the FaultState in effect (matches FaultState.id).
uint32 fault_id

ChannelStat[] channels
