"""Files in and out: recorded traces, parameter files, Simulink/MATLAB references and exports, staged writes, and the run's inputs built from options or recordings."""
