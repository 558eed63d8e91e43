# pre-commit install   (then every commit runs what .ci/run checks first)
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types_or: [python, pyi]
      - id: codespell
        name: codespell
        entry: codespell
        language: python
        additional_dependencies: ["codespell==2.4.3"]
        types: [text]
