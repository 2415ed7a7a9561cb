# twin/: adapts LCM messages to the press model.
