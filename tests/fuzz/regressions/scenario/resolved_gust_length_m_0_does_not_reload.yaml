drag: {enabled: true}
wind: {gusts: [{amplitude_mps: 1, direction_ned: [1, 0, 0], start_s: 0, duration_s: 2}]}
