# Sourced by the other scripts: make (once) and activate the project's virtual
# environment in .venv, with the package installed editable and its extras.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$top"
python="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    echo "shockbed: creating .venv with $($python --version)" >&2
    "$python" -m venv .venv
fi
# reinstall only when pyproject.toml changed since the last install
stamp=.venv/.shockbed-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e ".[workflow,test]"
    touch "$stamp"
fi
export PATH="$top/.venv/bin:$PATH"
