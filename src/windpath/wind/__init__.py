"""The wind (or current) the vehicle flies through: per-cell Gaussian fields, forecasts over time, the wind triangle, and the paper's scenarios."""
