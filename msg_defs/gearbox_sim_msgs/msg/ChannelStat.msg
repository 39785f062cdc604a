# Statistics of one channel over one window (see ChannelStats). SI units.

# Channel name, as in SignalChunk.channel_names (e.g. "sensor1_x").
string name
# Unit of rms and peak, as in SignalChunk.channel_units (e.g. "m/s^2").
string unit

# Root mean square, in unit.
float64 rms
# Largest absolute value, in unit.
float64 peak
# Non-excess kurtosis (fourth standardized moment; 3 for Gaussian noise).
float64 kurtosis
# peak / rms (dimensionless).
float64 crest_factor
