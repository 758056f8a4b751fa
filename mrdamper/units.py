"""Units of every parameter as simulated (SI; z dimensionless), the one
place the identification's output and the report take them from. (The
units Table 3.1 prints are in :data:`mrdamper.thesis.TABLE_3_1_PRINTED_UNITS`.)"""

#: Parameter -> its unit as simulated.
UNITS = {"alpha_a": "N", "alpha_b": "N/A", "c0a": "N s/m", "c0b": "N s/m/A",
         "c1a": "N s/m", "c1b": "N s/m/A", "k0a": "N/m", "k0b": "N/m/A",
         "k0": "N/m", "k1": "N/m", "gamma": "1/m^n", "beta": "1/m^n",
         "A": "-", "n": "-", "eta": "1/s", "x0": "m"}

