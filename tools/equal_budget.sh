#!/usr/bin/env bash
# The README's equal-budget table: NEAT, the GA, DQN and PPO on the seated and standing riders, DDPG seated and
# SAC standing, each with 6000 simulated seconds of learning (100 episodes of 60 s: evolution 20 genomes x 5
# generations, RL 60000 decisions of 0.1 s, DDPG 20000 of 0.3 s), seed 1, one process at a time. Then the table rows (tools/compare_table.py).
#   bash tools/equal_budget.sh RUNS_DIR [MODEL ...]   (MODEL: seated, standing; default both; about 40 min of one core)
set -euo pipefail
out=${1:?usage: bash tools/equal_budget.sh RUNS_DIR [seated] [standing]}
shift
models=${*:-seated standing}
for m in $models; do case $m in seated|standing) ;; *) echo "equal_budget.sh: unknown model $m (seated or standing)" >&2; exit 2;; esac; done
want() { case " $models " in *" ${1#*_} "*) return 0;; esac; return 1; }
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
  swingbullet evolve --algo "${run%%_*}" --model "${run#*_}" --config "$out/cfg/$run.ini" --workers 1 --seed 1 \
      --out "$out/$run"
done
for run in dqn_seated ppo_seated ddpg_seated dqn_standing ppo_standing sac_standing; do
  want "$run" || continue
  swingbullet train --config "$here/examples/rl/$run.toml" --seed 1 --out "$out/$run"
done
cd "$out"
for model in $models; do
  extra=$([ $model = seated ] && echo ddpg_seated || echo sac_standing)
  python "$here/tools/compare_table.py" neat_$model ga_$model dqn_$model ppo_$model $extra --duration 60 --actions
  python "$here/tools/compare_table.py" ppo_$model/last.zip --sample 1 --duration 60
done
