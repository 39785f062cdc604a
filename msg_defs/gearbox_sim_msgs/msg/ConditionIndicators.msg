# Condition indicators computed over a window of one signal channel
# (e.g. rms, kurtosis, crest_factor, fm0, fm4, na4, nb4, m6a, er).

# stamp: time of the end of the analysed window.
std_msgs/Header header

# Channel the indicators were computed from (as in SignalChunk.channel_names).
string source_channel
# Length of the analysed window, s.
float64 window_duration

# names[i] names values[i]; units are those of the indicator (most are dimensionless).
string[] names
float64[] values
# The same values by name, with units (selectable by name in Foxglove and
# PlotJuggler): indicators[:]{name=="kurtosis"}.value
NamedValue[] indicators

# Overall assessment (same levels as diagnostic_msgs/DiagnosticStatus).
uint8 OK=0
uint8 WARN=1
uint8 ERROR=2
uint8 level
# Human-readable explanation of the level.
string message
