name: cycle
links: &l [{length: 0.5, density: 0.2, rigidity: 1.0, modes: 1, extra: *l}]
