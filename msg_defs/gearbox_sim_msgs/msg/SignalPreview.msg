# A decimated preview of the accelerometer channels: one message per bin of
# consecutive raw samples (default 256 samples = 5 ms at 51.2 kHz, so 200 points
# per second per channel), so Foxglove and PlotJuggler plot it as a time series,
# e.g. /gearbox/preview.channels[:]{name=="sensor1_x"}.max

# stamp: time of the FIRST sample of the bin; frame_id: that of the chunk.
std_msgs/Header header

# Index of the bin's first sample since the start of the run (as in SignalChunk).
uint64 first_sample_index
# Number of raw samples summarised per channel.
uint32 samples
# id of the FaultState in effect (matches FaultState.id).
uint32 fault_id

PreviewValue[] channels
