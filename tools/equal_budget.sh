#!/usr/bin/env bash
# The README's equal-budget table: NEAT, the GA, DQN and PPO on the seated and standing riders, DDPG seated and
# SAC standing, each with 6000 simulated seconds of learning (100 episodes of 60 s: evolution 20 genomes x 5
# generations, RL 60000 decisions of 0.1 s, DDPG 20000 of 0.3 s), seed 1, one process at a time. Then the table rows (tools/compare_table.py).
#   bash tools/equal_budget.sh RUNS_DIR [MODEL ...]   (MODEL: seated, standing; default both; about 40 min of one core)
# Run again with the same RUNS_DIR after a stop: the runs already there are continued (--resume; a finished one
# trains no further) and the missing ones started.
set -euo pipefail
usage="usage: bash tools/equal_budget.sh RUNS_DIR [seated] [standing]"
case ${1-} in
  -h|--help) sed -n '2,/^set /{/^set /d;s/^# \{0,1\}//;p}' "$0"; exit 0;;
  '') echo "equal_budget.sh: error: give the directory for the runs ($usage; --help explains)" >&2; exit 2;;
  -*) echo "equal_budget.sh: error: RUNS_DIR '$1' starts with '-': give a directory name ($usage; --help explains)" >&2
      exit 2;;
esac
out=$1
shift
models=${*:-seated standing}
for m in $models; do case $m in seated|standing) ;; *) echo "equal_budget.sh: error: unknown model $m (seated or standing)" >&2; exit 2;; esac; done
if [ -e "$out" ] && [ ! -d "$out" ]; then
  echo "equal_budget.sh: error: RUNS_DIR $out is a file: give a directory" >&2; exit 2
fi
want() { case " $models " in *" ${1#*_} "*) return 0;; esac; return 1; }
again() { [ -f "$out/$1/run.json" ] && echo --resume; return 0; }  # a run already there is continued
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out/cfg"
for run in neat_seated ga_seated neat_standing ga_standing; do
  want "$run" || continue
  # the shipped config with 20 genomes, 5 generations and 60 s episodes (standing: eq. 71 from 5 deg)
  sed -E -e 's/^pop_size *=.*/pop_size = 20/' -e 's/^population_size *=.*/population_size = 20/' \
      -e 's/^generations *=.*/generations = 5/' -e 's/^episode *=.*/episode = 60/' \
      "$here/neat_configs/$run.ini" > "$out/cfg/$run.ini"
  case $run in *standing) sed -i -E -e 's/^fitness *=.*/fitness = eq71/' -e 's/^theta0_deg *=.*/theta0_deg = 5/' \
                                   "$out/cfg/$run.ini";; esac
  # shellcheck disable=SC2046
  swingbullet evolve --algo "${run%%_*}" --model "${run#*_}" --config "$out/cfg/$run.ini" --workers 1 --seed 1 \
      --out "$out/$run" $(again "$run")
done
for run in dqn_seated ppo_seated ddpg_seated dqn_standing ppo_standing sac_standing; do
  want "$run" || continue
  # shellcheck disable=SC2046
  swingbullet train --config "$here/examples/rl/$run.toml" --seed 1 --out "$out/$run" $(again "$run")
done
cd "$out"
for model in $models; do
  extra=$([ $model = seated ] && echo ddpg_seated || echo sac_standing)
  python "$here/tools/compare_table.py" neat_$model ga_$model dqn_$model ppo_$model $extra --duration 60 --actions
  python "$here/tools/compare_table.py" ppo_$model/last.zip --sample 1 --duration 60
done
