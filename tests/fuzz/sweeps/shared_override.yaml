l: &l {length: 0.4, density: 0.2, rigidity: 1.0, modes: 1}
runs:
  - {links: [*l]}
  - {links[0]: *l}
