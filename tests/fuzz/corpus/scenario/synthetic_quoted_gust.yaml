name: "a: b # c"
duration_s: 1
wind: {gusts: [{amplitude_mps: 1, direction_ned: [1, 0, 0], start_s: 0.5, length_m: 2, hold_s: 0.1}]}
drag: {enabled: true}
seed: 18446744073709551615
