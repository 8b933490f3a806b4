# The benchmarks' three-parameter calibration (bench-calibrate.sh, bench-diagnose.sh DEVICE=default):
# the hidden truth and the free parameters' ranges, in one place.
truth_kv=9e10 truth_f0=55000 truth_phi=24

# The [[parameter]] tables of k_v, f0 and the rock friction (TOML, to stdout).
three_parameters_toml() {
  cat <<'EOT'
[[parameter]]
key = "rock_kv_N_m3"
min = 3e10
max = 6e11
scale = "log"
[[parameter]]
key = "f0_Pa_m"
min = 25000
max = 200000
scale = "log"
[[parameter]]
key = "rock_friction_deg"
min = 12
max = 40
EOT
}
