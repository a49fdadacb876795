# clearbag_sim: the MuJoCo world, bag states, camera renderer and sensor model, outcomes.
