? [a, b]
: 1
links:
  - {? {x: 1} : 2}
