# A named number with its unit, so tools select it by name,
# e.g. Foxglove: /gearbox/indicators.indicators[:]{name=="kurtosis"}.value

string name
float64 value
# Unit of value ("-" for dimensionless).
string unit
