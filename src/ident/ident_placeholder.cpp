// placeholder until the identification stage lands
