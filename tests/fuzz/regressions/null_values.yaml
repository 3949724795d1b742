links:
  - {length: ~, density: , rigidity: null, modes: }
payload: ~
boundary_conditions: {reference_angles: ~, first_moment: ~}
default_scenario: ~
