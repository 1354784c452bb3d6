%YAML:1.0
rows: 6
cols: 1
data:
  - [0]
  - [0]
  - [0]
  - [0]
  - [0]
  - [0]
