id: bad-tab
parameters:
	m1: {}
