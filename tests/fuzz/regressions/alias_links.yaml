link: &l {length: 0.5, density: 0.2, rigidity: 1, modes: 1}
links: [*l, *l]
