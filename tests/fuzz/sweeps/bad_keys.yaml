grid:
  "links[": [1]
  "": [2]
  "a=b": [3]
