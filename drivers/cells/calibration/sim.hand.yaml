hand_calibration: 1
note: "6 trials on cell sim"
servo_n_per_closure: 25.9278
hand_n_per_closure: 92.1518
spread: 0.553847
window_n: [0.2, 1]
trials: 6
items: [toy_cake, toy_cupcake]
travel_mm_per_closure: 185.352
