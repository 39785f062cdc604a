# One channel of one SignalPreview point: the raw samples of the bin summarised.

# Channel name, as in SignalChunk.channel_names.
string name
# Smallest and largest raw sample in the bin (peak-detect decimation, as an
# oscilloscope's: impacts stay visible however short they are), in the channel's unit.
float32 min
float32 max
# Mean of the bin (the signal low-passed by a boxcar of the bin length).
float32 mean
# Root mean square of the bin.
float32 rms
