# Conda environment of every rule (used only with --software-deployment-method conda); mirrors
# environment.txt, the pinned requirements. The rules run `python -m ergimit`, so ergimit must be
# importable in it too: with conda, run from the checkout with PYTHONPATH=$PWD (or pip install -e .).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.0
      - pyarrow==26.0.1
      - statsmodels==0.15.0
      - matplotlib==3.11.2
      - numba==0.68.1
      - PyYAML==6.0.3
      - jsonschema==4.26.0
      - pybullet==3.2.7
