"""The vehicle: airspeed, battery, power models and named presets."""
