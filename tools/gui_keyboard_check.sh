#!/bin/bash
# The PyBullet window and the keyboard controller under a virtual display (Xvfb), driven by xdotool.
#   apt-get install -y xvfb xdotool      (Debian; Mesa's software OpenGL comes with them)
#   tools/gui_keyboard_check.sh          exit 0 when the swing responded to the keys, 1 when not
# Opens `swingbullet simulate --model pendulum --controller keyboard --gui` for 12 s, holds Up and
# Down in turn (stand / squat), and checks in trajectory.csv that the rope length moved between
# its stops (2.5 and 3.5 m). Without key presses the keyboard rider holds its start posture.
set -euo pipefail
command -v xvfb-run >/dev/null && command -v xdotool >/dev/null || {
    echo "gui_keyboard_check: needs xvfb-run and xdotool (apt-get install -y xvfb xdotool)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/drive.sh" <<INNER
#!/bin/bash
swingbullet simulate --model pendulum --controller keyboard --gui --duration 12 --out "$out/run" &
pid=\$!
sleep 4
win=\$(xdotool search --onlyvisible --name "Bullet" | head -1)
for i in 1 2 3 4 5 6; do
  xdotool keydown --window "\$win" Up; sleep 0.7; xdotool keyup --window "\$win" Up
  xdotool keydown --window "\$win" Down; sleep 0.7; xdotool keyup --window "\$win" Down
done
wait \$pid
INNER
chmod +x "$out/drive.sh"
xvfb-run -a -s "-screen 0 1280x800x24" "$out/drive.sh" 2> "$out/stderr.txt" || { tail -5 "$out/stderr.txt" >&2; exit 1; }
python - "$out/run/trajectory.csv" <<'PY'
import csv, sys
q = [float(r["length_q_m"]) for r in csv.DictReader(open(sys.argv[1]))]
span = max(q) - min(q)
print(f"rope length {min(q):.3f} .. {max(q):.3f} m under the key presses (span {span:.3f} m)")
sys.exit(0 if span > 0.5 else 1)
PY
