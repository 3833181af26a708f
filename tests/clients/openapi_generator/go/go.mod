module example.com/rotation-service/go-check

go 1.23.0

require example.com/rotation-service/go-client v0.0.0

require gopkg.in/validator.v2 v2.0.1 // indirect

replace example.com/rotation-service/go-client => ./client
