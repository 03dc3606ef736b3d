wind: {gusts: [{[1, 2]: 3}]}
