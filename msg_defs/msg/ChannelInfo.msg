# One measurement channel of an AccelerationBlock, described the way an LMS SCADAS / Test.Lab
# channel table describes it (point id, direction, unit).
string name            # channel name, e.g. "head.ax"
string point           # measurement point id, e.g. "head", "spindle2", "spindle1"
string direction       # LMS direction: "+X", "+Y", "+RZ" (REP 103 axes of frame_id in the block header)
string unit            # engineering unit of the samples: "m/s^2" or "rad/s^2"
float64 sensitivity    # nominal transducer sensitivity in V per unit (recorded, not applied)
float64 noise_density  # sensor noise density in unit/sqrt(Hz) applied by the virtual sensor
float64 cutoff_hz      # anti-alias low-pass corner frequency in Hz
