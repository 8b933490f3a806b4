#!/usr/bin/env bash
# docs/config.md is `ballast config-keys`' output: every key of every config, once, from the schemas
# that read them. Regenerate it with: build/bin/ballast config-keys > docs/config.md
. "$(dirname "$0")/lib/preamble.sh"
"$ballast" config-keys > "$tmp/config.md"
diff -u "$src/docs/config.md" "$tmp/config.md" > "$tmp/diff" || fail "docs/config.md is stale (regenerate it with ballast config-keys): $(head -20 "$tmp/diff")"
# Every key once per table, and every mechanism key once in the whole file.
python3 - "$tmp/config.md" <<'EOT' || fail "a key is listed twice"
import sys, re
section, seen, mech = None, set(), set()
for line in open(sys.argv[1]):
    if line.startswith("## "):
        section, seen = line.strip(), set()
    m = re.match(r"\| `([^`]+)` \|", line)
    if m:
        key = m.group(1)
        assert key not in seen, (section, key)
        seen.add(key)
        if section == "## Mechanism keys":
            assert key not in mech, key
            mech.add(key)
assert {"normal_law", "crush_criterion", "unloading_stiffness_ratio", "weibull_m", "f0_Pa_m"} <= mech, mech
EOT
echo "config_keys: all checks passed"
